# MOLADIS frame spec v1 codec. Builds standalone (cmake -S firmware/lib/frame_spec) or as
# add_subdirectory(lib/frame_spec) of the firmware project. Targets:
#   moladis_frame_spec       device library (no heap, no exceptions, no iostream)
#   moladis_frame_spec_host  host helpers: JSON, whole sessions, testee logic
#   testee-cpp               conformance testee, written to ${CMAKE_BINARY_DIR}
#   frame_spec_tests         GoogleTest suite, under ASan+UBSan
cmake_minimum_required(VERSION 3.16)
project(moladis_frame_spec LANGUAGES CXX)

if(NOT CMAKE_CXX_STANDARD)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
endif()

option(MOLADIS_HOST_TOOLS "Build the host testee and tests of the frame spec codec" ON)

set(MOLADIS_FRAME_SPEC_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/control_command.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/crc32.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/frame_result.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/legacy.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/log_decoder.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/log_reassembler.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/session.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/session_encoder.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/signature.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/status.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/throw_summary.cpp
)
# The device flags that matter for correctness; the warnings are those of the cross build.
set(MOLADIS_FRAME_SPEC_FLAGS -Wall -Wextra -Wdouble-promotion -Werror -fno-exceptions -fno-rtti)

add_library(moladis_frame_spec STATIC ${MOLADIS_FRAME_SPEC_SOURCES})
target_include_directories(moladis_frame_spec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# gnu++14: the Arduino IDE's language for libraries (ArduinoCore-mbed cxxflags.txt).
target_compile_features(moladis_frame_spec PUBLIC cxx_std_14)
set_target_properties(moladis_frame_spec PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS ON)
target_compile_options(moladis_frame_spec PRIVATE ${MOLADIS_FRAME_SPEC_FLAGS})

if(MOLADIS_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  set(MOLADIS_FRAME_SPEC_HOST_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/host/src/codec.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/host/src/codec_json_read.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/host/src/codec_json_write.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/host/src/vault_json.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/host/src/json.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/host/src/signature.cpp
  )
  add_library(moladis_frame_spec_host STATIC ${MOLADIS_FRAME_SPEC_HOST_SOURCES})
  target_include_directories(moladis_frame_spec_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/host/include)
  target_link_libraries(moladis_frame_spec_host PUBLIC moladis_frame_spec)
  target_compile_options(moladis_frame_spec_host PRIVATE -Wall -Wextra -Werror)

  add_executable(testee-cpp ${CMAKE_CURRENT_SOURCE_DIR}/../../tools/testee_cpp.cpp)
  target_link_libraries(testee-cpp PRIVATE moladis_frame_spec_host)
  target_compile_options(testee-cpp PRIVATE -Wall -Wextra -Werror)
  set_target_properties(testee-cpp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  if(NOT CMAKE_CONFIGURATION_TYPES AND (NOT CMAKE_BUILD_TYPE OR CMAKE_BUILD_TYPE STREQUAL "Debug"))
    # The testee must chew through 10,000+ lines quickly; default to an optimised build.
    target_compile_options(moladis_frame_spec PRIVATE -O2)
    target_compile_options(moladis_frame_spec_host PRIVATE -O2)
    target_compile_options(testee-cpp PRIVATE -O2)
  endif()

  find_package(GTest)
  if(GTest_FOUND)
    enable_testing()
    add_subdirectory(tests)
  else()
    message(WARNING "GoogleTest not found (apt-get install libgtest-dev): frame_spec_tests not built")
  endif()
endif()
