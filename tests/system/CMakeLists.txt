# System tests: several parts together, on recorded or streamed data.
add_subdirectory(replay)    # demo logs through busrange-ecu: golden output, faults, power cycle
add_subdirectory(accuracy)  # SoC and range against the virtual bus's truth
add_subdirectory(piml)      # PBM against PIML on held-out logs of four plants
add_subdirectory(report)    # busrange report and busrange demo: the folders they write
add_subdirectory(ecu)       # host float = ECU float (QEMU)
add_subdirectory(hil)       # SocketCAN on vcan inside a VM
add_subdirectory(real_data) # the raw BMW i3 trips (../shared/data): energy and drivetrain checks
