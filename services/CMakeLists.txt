add_subdirectory(disturb)
