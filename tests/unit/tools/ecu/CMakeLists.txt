# busrange-ecu (tools/ecu) from the outside: exit codes and messages.
add_test(NAME ecu_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ecu_cli_test.sh $<TARGET_FILE:busrange-ecu>
         ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/work)
# The route image (busrange route --image) against its CSV through busrange-ecu.
add_test(NAME route_image_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/route_image_cli_test.sh $<TARGET_FILE:busrange-ecu> $<TARGET_FILE:busrange>
                 ${PROJECT_SOURCE_DIR}/data ${PROJECT_SOURCE_DIR}/tests/system/ecu/demo_route.csv
                 ${CMAKE_CURRENT_BINARY_DIR}/route_image_work)
