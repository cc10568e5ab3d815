# Benchmarks are scripts (bench/*.sh) driving build/bin/spmhd; nothing to build here yet.
