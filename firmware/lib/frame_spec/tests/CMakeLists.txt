# frame_spec_tests: one GoogleTest case per shared vector (both directions for round-trip
# vectors), API tests of the device codec, and a seeded fuzz loop. The codec sources are
# compiled into the test binary again so they run under AddressSanitizer and UBSan too.
option(MOLADIS_FRAME_SPEC_SANITIZE "Build frame_spec_tests with -fsanitize=address,undefined" ON)

get_filename_component(MOLADIS_SPEC_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../../../shared/frame_spec" ABSOLUTE)

add_executable(frame_spec_tests
  test_main.cpp
  test_support.cpp
  vector_test.cpp
  encoder_test.cpp
  codec_test.cpp
  fuzz_test.cpp
  reassembler_test.cpp
  signature_test.cpp
  ${MOLADIS_FRAME_SPEC_SOURCES}
  ${MOLADIS_FRAME_SPEC_HOST_SOURCES}
)
target_include_directories(frame_spec_tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/../src
  ${CMAKE_CURRENT_SOURCE_DIR}/../host/include
)
target_compile_definitions(frame_spec_tests PRIVATE MOLADIS_SPEC_DIR="${MOLADIS_SPEC_DIR}")
target_compile_options(frame_spec_tests PRIVATE -Wall -Wextra -Werror -g)
if(MOLADIS_FRAME_SPEC_SANITIZE)
  target_compile_options(frame_spec_tests PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  target_link_options(frame_spec_tests PRIVATE -fsanitize=address,undefined)
endif()
target_link_libraries(frame_spec_tests PRIVATE GTest::gtest)
add_test(NAME frame_spec_tests COMMAND frame_spec_tests)
