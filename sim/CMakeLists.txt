# Host simulation: drive cycles, vehicle files, the forward simulator, the virtual bus, the metrics.
# Host-only. Each folder is one library; the dependencies read bottom-up.
add_subdirectory(cycles)    # busrange_sim_cycles: FASTSim/ADVISOR drive-cycle CSV
add_subdirectory(config)    # busrange_sim_config: vehicle TOML <-> VehicleParams
add_subdirectory(simulate)  # busrange_sim_simulate: a cycle through the bus model
add_subdirectory(vbus)      # busrange_vbus_{plant,sensors,scenarios}: the virtual bus
add_subdirectory(metrics)   # busrange_sim_metrics: the thesis's metrics (Tables 5-10) over a run
