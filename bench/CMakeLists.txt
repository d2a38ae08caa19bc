# Benchmarks. Every executable named bench_* takes `--json FILE` and writes one flat JSON object
# of its figures there; `deploy/stork bench` runs them all and merges the objects into
# results/bench/summary.json. Benchmarks print; tests never time things.
include(dynamics.cmake OPTIONAL)
include(qp.cmake OPTIONAL)
include(sim.cmake OPTIONAL)
include(dds.cmake OPTIONAL)
include(planner.cmake OPTIONAL)
include(wbc.cmake OPTIONAL)
include(stack.cmake OPTIONAL)
