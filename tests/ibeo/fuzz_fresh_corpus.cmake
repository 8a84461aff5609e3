# cmake -DFROM=<checked-in corpus> -DTO=<work folder> -P fuzz_fresh_corpus.cmake
# A fresh copy for each fuzz run: libFuzzer adds the inputs it finds to its corpus folder, and the
# checked-in seeds must stay as they are.
file(REMOVE_RECURSE ${TO}/corpus)
file(MAKE_DIRECTORY ${TO}/corpus)
file(GLOB _seeds ${FROM}/*)
file(COPY ${_seeds} DESTINATION ${TO}/corpus)
