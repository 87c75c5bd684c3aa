# busrange-ecu (tools/ecu) from the outside: exit codes and messages.
add_test(NAME ecu_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ecu_cli_test.sh $<TARGET_FILE:busrange-ecu>
         ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/work)
