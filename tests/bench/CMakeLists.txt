# Google Benchmark programs; results go to tests/bench/RESULTS.md.
