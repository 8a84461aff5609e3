# bench_e2e: end-to-end replay throughput, per-node latency and long-drive memory of whole graphs.
configure_file(e2e_bench.py ${PROJECT_BINARY_DIR}/bin/bench_e2e COPYONLY)

roadwork_add_benchmark(output_nodes SOURCES output_nodes_bench.cpp LIBRARIES roadwork_annotate roadwork_summary_text)
