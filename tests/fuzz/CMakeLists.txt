# libFuzzer targets (configure with CXX=clang++ -DSONOSERVO_FUZZ=ON). Seed corpora in corpus/.
function(sonoservo_fuzzer name)
  add_executable(${name} ${name}.cpp fuzz_support.cpp)
  target_link_libraries(${name} PRIVATE sonoservo_protocol sonoservo_test_flags)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

sonoservo_fuzzer(fuzz_datagram)
sonoservo_fuzzer(fuzz_stream)
sonoservo_fuzzer(fuzz_semantic)

# Joint-bus parsers: the SLCAN line decoder and the CANopen master's frame handlers.
function(sonoservo_bus_fuzzer name lib)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${lib} sonoservo_test_flags)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_slcan.cpp)
  sonoservo_bus_fuzzer(fuzz_slcan sonoservo_can)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_canopen.cpp)
  sonoservo_bus_fuzzer(fuzz_canopen sonoservo_canopen)
endif()
