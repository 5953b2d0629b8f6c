"""Rule trend: the nightly history (benchmarks/results/table.jsonl) -> results/trend.png."""
from wrivinder.logs import logging_to
from wrivinder.trend import plot_trend, read_history

with logging_to(snakemake.log[0]):
    plot_trend(read_history(snakemake.input[0]), snakemake.output[0])
