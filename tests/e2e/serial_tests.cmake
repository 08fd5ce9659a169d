# Included by ctest after the file gtest_discover_tests() generates (TEST_INCLUDE_FILES), which
# lists the discovered tests in e2e_tests_TESTS. Each keeps a broker, catenaryd, a replay at
# x10 and a recorder busy, then runs two direct replays: it takes both cores of the 2-core CI
# machine (PROCESSORS 2, so that `ctest -j2` runs nothing beside it), and never runs at the
# same time as another test of the lock whatever -j says. Beside a CPU-heavy test a feed of
# x10 stalls for seconds now and then, and the daemon rightly calls the streams stale. The
# flood test (flood_test.cc) is one of them: its flooders and the broker take both cores for
# 60 s, and its RSS bound is about catenaryd alone.
if(e2e_tests_TESTS)
  set_tests_properties(${e2e_tests_TESTS} PROPERTIES RESOURCE_LOCK catenary_e2e PROCESSORS 2)
endif()
