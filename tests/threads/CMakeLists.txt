# The thread-safety test (issue 12): one shared table, source, Closures/Model and ChuteProblem,
# used from several threads at once; each thread's results must equal one thread's bit for bit.
# It runs in every build (label "threads"); scripts/sanitize thread builds and runs it under
# ThreadSanitizer, where a data race fails it.
add_executable(test_threads test_threads.cpp)
target_link_libraries(test_threads PRIVATE granflow_test_paths granflow_solvers GTest::gtest_main Threads::Threads)
gtest_discover_tests(test_threads DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS threads)
