# bench_detector: inference at 640x352 through OpenCV DNN and LibTorch (when built).
if(TARGET roadwork_yolo_torch_backend)
  roadwork_add_benchmark(detector SOURCES detector_bench.cpp LIBRARIES roadwork_yolo_torch_backend opencv_imgcodecs)
  target_compile_definitions(bench_detector PRIVATE ROADWORK_BENCH_TORCH=1)
else()
  roadwork_add_benchmark(detector SOURCES detector_bench.cpp LIBRARIES roadwork_yolo_common opencv_imgcodecs)
endif()
