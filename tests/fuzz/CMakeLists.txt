# libFuzzer targets (configure with CXX=clang++ -DSONOSERVO_FUZZ=ON). Seed corpora in corpus/.
function(sonoservo_fuzzer name)
  add_executable(${name} ${name}.cpp fuzz_support.cpp)
  target_link_libraries(${name} PRIVATE sonoservo_protocol sonoservo_test_flags)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

sonoservo_fuzzer(fuzz_datagram)
sonoservo_fuzzer(fuzz_stream)
sonoservo_fuzzer(fuzz_semantic)
