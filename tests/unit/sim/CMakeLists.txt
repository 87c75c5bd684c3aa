add_subdirectory(cycles)
add_subdirectory(config)
add_subdirectory(simulate)
add_subdirectory(vbus)
