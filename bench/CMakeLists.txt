add_executable(stoft_micro_bench planner_bench.cpp)
target_link_libraries(stoft_micro_bench PRIVATE stoft::planners benchmark::benchmark)
stoft_target_defaults(stoft_micro_bench)

add_executable(stoft_model_bench model_bench.cpp)
target_link_libraries(stoft_model_bench PRIVATE stoft::sim benchmark::benchmark)
stoft_target_defaults(stoft_model_bench)

add_executable(stoft_plan_tuning plan_tuning.cpp)
target_link_libraries(stoft_plan_tuning PRIVATE stoft::reports)
stoft_target_defaults(stoft_plan_tuning)
