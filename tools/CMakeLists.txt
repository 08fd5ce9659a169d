add_subdirectory(catenary-sim)
