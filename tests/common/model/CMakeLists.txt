# Tests of the exact model. FCL is the independent reference for box overlap.
find_package(fcl REQUIRED)
ctab_add_test(obb_sat_test SOURCES obb_test.cc sat_fcl_test.cc LIBS ctab_model fcl)
ctab_add_test(delta_robot_test SOURCES delta_robot_test.cc LIBS ctab_model ctab_config)
ctab_add_test(exact_check_test SOURCES exact_check_test.cc LIBS ctab_swept ctab_config ctab_model fcl)
ctab_add_test(arm_lanes_test SOURCES arm_lanes_test.cc LIBS ctab_model ctab_config)
ctab_add_test(pair_states_test SOURCES pair_states_test.cc LIBS ctab_swept ctab_config ctab_model)
# Compares Eigen's R = A^T B with the lanes' bit for bit: no fused
# multiply-add here either, as in ctab_model.
ctab_add_test(sat_lanes_test SOURCES sat_lanes_test.cc LIBS ctab_model ctab_config)
target_compile_options(sat_lanes_test PRIVATE -ffp-contract=off)
ctab_add_test(query_pair_states_test SOURCES query_pair_states_test.cc LIBS ctab_swept ctab_config ctab_model)
