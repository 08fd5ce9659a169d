// The one source of catenary_test_pch (tests/CMakeLists.txt): the target exists to build the
// precompiled header that the test executables share; it holds no code.
