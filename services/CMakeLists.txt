add_subdirectory(disturb)
add_subdirectory(planner)
add_subdirectory(estimator)
