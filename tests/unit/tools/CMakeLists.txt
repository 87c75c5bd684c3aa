add_subdirectory(dbcgen)
add_subdirectory(busrange)
add_subdirectory(ecu)
add_subdirectory(train)
