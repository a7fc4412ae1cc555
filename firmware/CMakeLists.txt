# MOLADIS firmware, host build: the portable core, its tests, the device simulator and a
# type-check of the Arduino layer against stand-in headers.
#   cmake -S firmware -B build/firmware && cmake --build build/firmware -j2
#   ctest --test-dir build/firmware --output-on-failure
# Targets: moladis_core, core_tests (GoogleTest, ASan+UBSan), moladis-devsim,
# arduino_typecheck (moladis/ against host/), plus those of lib/frame_spec (moladis_frame_spec,
# testee-cpp, frame_spec_tests). The device build is the sketch moladis/ (arduino-cli, IDE, platformio.ini); the cross-build of the
# core for the Cortex-M4F is cross/build.sh.
cmake_minimum_required(VERSION 3.16)
project(moladis_firmware LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
enable_testing()

add_subdirectory(lib/frame_spec)

# The warnings of the cross build, so host and device disagree on nothing.
set(MOLADIS_DEVICE_FLAGS -Wall -Wextra -Wdouble-promotion -Werror -fno-exceptions -fno-rtti)

file(GLOB MOLADIS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/core/src/*.cpp)
add_library(moladis_core STATIC ${MOLADIS_CORE_SOURCES})
target_include_directories(moladis_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lib/core/src)
target_link_libraries(moladis_core PUBLIC moladis_frame_spec)
target_compile_options(moladis_core PRIVATE ${MOLADIS_DEVICE_FLAGS})
# What the Arduino IDE compiles libraries in (the core's cxxflags.txt): C++17 must not creep in.
set_target_properties(moladis_core PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS ON)

# The same core, instrumented, for the tests: sanitizers catch what the device would not.
# vptr checks need RTTI, which the device code is built without.
set(MOLADIS_SANITIZE -fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
  -fno-sanitize-recover=all)
file(GLOB MOLADIS_FRAME_SPEC_DEVICE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/frame_spec/src/*.cpp)
add_library(moladis_core_asan STATIC ${MOLADIS_CORE_SOURCES} ${MOLADIS_FRAME_SPEC_DEVICE_SOURCES})
target_include_directories(moladis_core_asan PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/lib/core/src ${CMAKE_CURRENT_SOURCE_DIR}/lib/frame_spec/src)
target_compile_options(moladis_core_asan PUBLIC ${MOLADIS_SANITIZE} PRIVATE ${MOLADIS_DEVICE_FLAGS})
target_link_options(moladis_core_asan PUBLIC ${MOLADIS_SANITIZE})
set_target_properties(moladis_core_asan PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS ON)

# Device simulator: the real core behind fake IMU, clock and BLE.
add_executable(moladis-devsim tools/devsim.cpp tools/devsim_continuous.cpp tools/capture_csv.cpp)
target_include_directories(moladis-devsim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_libraries(moladis-devsim PRIVATE moladis_core)
target_compile_options(moladis-devsim PRIVATE -Wall -Wextra -Werror)
set_target_properties(moladis-devsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(NOT CMAKE_BUILD_TYPE OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  # The web tests run devsim many times; an optimised core keeps that quick.
  target_compile_options(moladis_core PRIVATE -O2)
  target_compile_options(moladis-devsim PRIVATE -O2)
endif()

# The sketch (moladis/), compiled against the stand-in headers of host/: a quick type-check of
# every ArduinoBLE, Wire, sensor-library and SSD1306Ascii call where the real SDK is absent
# (tests/arduino_sdk_check.sh compiles the same files against the real one). Not linked.
file(GLOB MOLADIS_SKETCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/moladis/*.cpp)
add_library(arduino_typecheck OBJECT ${MOLADIS_SKETCH_SOURCES})
target_include_directories(arduino_typecheck PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/host ${CMAKE_CURRENT_SOURCE_DIR}/moladis)
target_link_libraries(arduino_typecheck PRIVATE moladis_core)
target_compile_options(arduino_typecheck PRIVATE ${MOLADIS_DEVICE_FLAGS})
set_target_properties(arduino_typecheck PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS ON)

find_package(GTest REQUIRED)
file(GLOB MOLADIS_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
# json.cpp: the codec's host JSON reader (std only), so tests read spec.json the one way.
# ble_link.cpp + fake_arduino.cpp: the sketch's BLE link against a fake ArduinoBLE with the
# real stack's re-entrancy (tests/fake_arduino/fake_ble.h), for ble_reentrancy_test.cpp.
add_executable(core_tests ${MOLADIS_CORE_TESTS} tools/capture_csv.cpp
  lib/frame_spec/host/src/json.cpp moladis/ble_link.cpp tests/fake_arduino/fake_arduino.cpp)
target_include_directories(core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests
  ${CMAKE_CURRENT_SOURCE_DIR}/tools ${CMAKE_CURRENT_SOURCE_DIR}/lib/frame_spec/host/include
  ${CMAKE_CURRENT_SOURCE_DIR}/host ${CMAKE_CURRENT_SOURCE_DIR}/moladis)
target_link_libraries(core_tests PRIVATE moladis_core_asan GTest::gtest GTest::gtest_main)
target_compile_options(core_tests PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(core_tests PRIVATE
  MOLADIS_REPO_ROOT="${CMAKE_CURRENT_SOURCE_DIR}/.."
  MOLADIS_DEVSIM="$<TARGET_FILE:moladis-devsim>")
add_dependencies(core_tests moladis-devsim)
include(GoogleTest)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# core/bmm150.h against Bosch's own bmm150.c, compiled from the Arduino SDK's
# Arduino_BMI270_BMM150 1.2.3 with BMM150_USE_FLOATING_POINT (the SDK is not ours to commit;
# it is found as arduino/sdk_check.sh finds it). Without the SDK the test does not exist and
# configure says so: core_tests still checks the formulas against a transcription.
set(MOLADIS_SDK "$ENV{MOLADIS_ARDUINO_SDK}")
if(NOT MOLADIS_SDK)
  set(MOLADIS_SDK ${CMAKE_CURRENT_SOURCE_DIR}/../../shared/arduino-sdk)
endif()
set(MOLADIS_BOSCH_BMM150 ${MOLADIS_SDK}/libraries/Arduino_BMI270_BMM150-1.2.3/src/utilities/BMM150-Sensor-API)
if(EXISTS ${MOLADIS_BOSCH_BMM150}/bmm150.c)
  add_library(bosch_bmm150_float STATIC ${MOLADIS_BOSCH_BMM150}/bmm150.c)
  target_include_directories(bosch_bmm150_float PUBLIC ${MOLADIS_BOSCH_BMM150})
  target_compile_definitions(bosch_bmm150_float PUBLIC BMM150_USE_FLOATING_POINT)
  add_executable(bmm150_bosch_test tests/bosch/bmm150_bosch_test.cpp)
  target_link_libraries(bmm150_bosch_test PRIVATE bosch_bmm150_float moladis_core_asan
    GTest::gtest GTest::gtest_main)
  target_compile_options(bmm150_bosch_test PRIVATE -Wall -Wextra -Werror)
  gtest_discover_tests(bmm150_bosch_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
else()
  message(STATUS "bmm150_bosch_test not built: no ${MOLADIS_BOSCH_BMM150}/bmm150.c (set MOLADIS_ARDUINO_SDK)")
endif()
