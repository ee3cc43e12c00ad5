# runtime: what joins the stages — time, stamped values, poses, queues,
# mailboxes, stage threads, the fixed-rate loop and per-frame tracing.
add_library(arfluid_runtime INTERFACE)
target_include_directories(arfluid_runtime INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(arfluid_runtime INTERFACE Eigen3::Eigen moodycamel Threads::Threads)
