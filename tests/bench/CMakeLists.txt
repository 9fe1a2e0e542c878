# (filled in by its owner)

# Simulator stereo rendering (hw_bridge/sim): <= 1 ms median per 128x96 pair.
ef_benchmark(render_bench SOURCES render_bench.cpp DEPS ef_sim)
