# Real-data checks (issue 17): the BMW i3 trips of the TUM dataset. They are not in the
# repository: CI has the shared folder beside the clone, so the path is relative to the
# source tree; the test skips (exit 77) where the folder is missing.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(BUSRANGE_I3_TRIPS "${PROJECT_SOURCE_DIR}/../shared/data/bmw-i3-real-driving"
    CACHE PATH "folder of the TUM BMW i3 trips (Trip*.csv)")

# Bands (docs/real-data.md, "Independent checks of the raw data"): for each trip whose car SoC
# falls >= 5 %, -integral V*I dt within +-15 % of the SoC drop x 22.0 kWh and -integral I dt
# within +-15 % of the SoC drop x 60 Ah; TripB02 (its SoC lags a 20 kW heater start) held to
# +-40 %, and failing if it ever comes within +-15 %. Torque x speed against -V*I - P_heat - P_AC:
# traction slope 0.85..1.00, regen slope 0.85..1.05, correlation >= 0.93 in both.
add_test(NAME real_data_checks
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/real-data/check_trips.py
                 ${BUSRANGE_I3_TRIPS} --vehicle ${PROJECT_SOURCE_DIR}/data/vehicles/bmw_i3_60ah.toml
                 --check --min-dsoc 5 --band 0.15 --outlier TripB02:0.40
                 --trac-slope 0.85:1.00 --regen-slope 0.85:1.05 --min-r 0.93)
set_tests_properties(real_data_checks PROPERTIES LABELS real_data SKIP_RETURN_CODE 77 TIMEOUT 120)

# The i3 vehicle file loads and gives a car's consumption (no trip data needed).
add_test(NAME i3_vehicle_plausible
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_i3_vehicle.py
                 $<TARGET_FILE:busrange> ${PROJECT_SOURCE_DIR})
set_tests_properties(i3_vehicle_plausible PROPERTIES LABELS real_data TIMEOUT 120)

# The firmware on the trips, cross-validated in 3 folds (summer and winter in each): import,
# per-fold calibration (capacity, resistance, aux) and network, evaluate PBM against PIML with
# and without grade, and the electric-machine check (tools/real-data/i3_crossval.py, about a
# minute). It asserts every recorded median |metric| over the 15 trips within 20 % (+ 0.05) of
# the value achieved (i3_crossval_expected.json), so that a regression fails.
add_test(NAME i3_crossval
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/real-data/i3_crossval.py ${BUSRANGE_I3_TRIPS}
                 ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/i3_crossval
                 --json ${CMAKE_CURRENT_BINARY_DIR}/i3_crossval.json
                 --check ${CMAKE_CURRENT_SOURCE_DIR}/i3_crossval_expected.json)
set_tests_properties(i3_crossval PROPERTIES LABELS "real_data;accuracy" SKIP_RETURN_CODE 77 TIMEOUT 600)
