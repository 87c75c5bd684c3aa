# The busrange command line. Each subcommand lives in its own cmd_*.cpp and registers
# itself (see command.hpp), so parts of the project add commands without touching main.
find_package(CLI11 REQUIRED)

# busrange log: candump logs through the DBC (to/from CSV, stats, synth), a library so
# that its tests and the decode benchmark link the same code.
add_library(busrange_cli_log STATIC
  log/log_csv.cpp
  log/log_messages.cpp
  log/log_stats.cpp
  log/log_synth.cpp)
target_link_libraries(busrange_cli_log PUBLIC busrange_hal_host busrange_dbc_bus PRIVATE busrange_host_warnings)

# busrange extract: the regen network's training set from dyno logs (docs/nn.md), a
# library so that its tests run the same code.
add_library(busrange_cli_extract STATIC extract/regen_extract.cpp)
target_link_libraries(busrange_cli_extract PUBLIC busrange_cli_log busrange_hal_host busrange_firmware
                      PRIVATE busrange_host_warnings)

# busrange evaluate: a log replayed through the firmware app, as the metrics see it (PBM
# against PIML), a library so that the PIML tests run the same code.
add_library(busrange_cli_evaluate STATIC evaluate/log_evaluation.cpp evaluate/log_scores.cpp evaluate/evaluate_job.cpp
            evaluate/streamed_range.cpp)
target_link_libraries(busrange_cli_evaluate PUBLIC busrange_app busrange_hal_host busrange_sim_metrics
                      busrange_cli_extract busrange_nn_file busrange_sim_config busrange_vbus_scenarios CLI11::CLI11
                      PRIVATE busrange_host_warnings)

# busrange import: measured data (the TUM BMW i3 trips) as logs on the bus DBC (docs/real-data.md).
add_library(busrange_cli_import STATIC import/tum_i3.cpp)
target_link_libraries(busrange_cli_import PUBLIC busrange_hal_host busrange_dbc_bus busrange_sim_cycles busrange_firmware
                      PRIVATE busrange_host_warnings)

# busrange report: the evaluation as a folder of tables and gnuplot figures (docs/report.md).
add_library(busrange_cli_report STATIC report/report_writer.cpp)
target_link_libraries(busrange_cli_report PUBLIC busrange_cli_evaluate PRIVATE busrange_host_warnings)

add_executable(busrange
  main.cpp
  cmd_demo.cpp
  cmd_evaluate.cpp
  cmd_extract.cpp
  cmd_import.cpp
  cmd_log.cpp
  cmd_report.cpp
  cmd_route.cpp
  cmd_simulate.cpp
  cmd_vbus.cpp
  cmd_vehicle.cpp)
target_link_libraries(busrange PRIVATE
  busrange_cli_log          # log
  busrange_cli_extract      # extract
  busrange_cli_evaluate     # evaluate
  busrange_cli_report       # report
  busrange_cli_import       # import
  busrange_sim_simulate     # simulate
  busrange_nn_file          # simulate --regen piml --weights
  busrange_sim_config       # vehicle, simulate --vehicle
  busrange_vbus_scenarios   # vbus
  busrange_train            # demo: trains its network
  CLI11::CLI11 busrange_host_warnings)
# busrange demo's default drive cycles: the checkout's data folder (--data overrides it).
target_compile_definitions(busrange PRIVATE BUSRANGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
