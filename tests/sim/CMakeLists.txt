# Simulator tests (label sim): scenario validation, geometry and projection, the LUX-ECU model,
# rendering and ground truth, dataset masks and domain randomisation, and the sim.* nodes through
# the harness.
roadwork_add_test(sim_scenario_test LABEL sim SOURCES scenario_test.cpp LIBRARIES roadwork_simcore)
roadwork_add_test(sim_geometry_test LABEL sim SOURCES geometry_test.cpp LIBRARIES roadwork_simcore)
roadwork_add_test(sim_lidar_test LABEL sim SOURCES lidar_test.cpp LIBRARIES roadwork_simcore)
roadwork_add_test(sim_render_test LABEL sim SOURCES render_test.cpp LIBRARIES roadwork_simcore)
roadwork_add_test(sim_truth_test LABEL sim SOURCES truth_test.cpp LIBRARIES roadwork_simcore)
roadwork_add_test(sim_dataset_test LABEL sim SOURCES dataset_test.cpp LIBRARIES roadwork_simcore)
roadwork_add_test(sim_nodes_test LABEL sim SOURCES nodes_test.cpp LIBRARIES roadwork_simcore)
# The CLI test runs roadwork-sim; the graph test loads the plugin from the build's plugin folder.
add_dependencies(sim_scenario_test roadwork-sim)
add_dependencies(sim_nodes_test roadwork_sim)
