# bench_ibeo_parse: IDC parsing throughput against reading the file (docs/benchmarks.md).
roadwork_add_benchmark(ibeo_parse SOURCES ibeo_parse_bench.cpp LIBRARIES roadwork_ibeo_convert)
