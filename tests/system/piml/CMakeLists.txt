# PBM against PIML on held-out data of four plants (issue 10, Results): the bundled network and
# the same trained with seeds 2-5, against the fitted table; asserts the issue's bounds per
# (plant, log) pair, as the mean over the seeds, except the known gaps in piml_table.py.
# About 2 minutes in Release: label accuracy.
add_test(NAME piml_results COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/piml_results.sh ${CMAKE_BINARY_DIR}
                                   ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(piml_results PROPERTIES LABELS accuracy TIMEOUT 1200)
