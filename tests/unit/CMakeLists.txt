# Unit tests, one folder per source folder (tests/unit/<path> tests <path>).
add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(dbc)
add_subdirectory(sim)
add_subdirectory(tools)
