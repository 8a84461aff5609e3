# Simulator throughput: camera frames rendered per second at 1820x940, ECU cycles per second.
roadwork_add_benchmark(sim SOURCES sim_bench.cpp LIBRARIES roadwork_simcore)
