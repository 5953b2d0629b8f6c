"""Rule results_table: every scene's metrics.json -> results/table.csv, table.md, table.tex."""
from wrivinder.logs import logging_to

with logging_to(snakemake.log[0]) as log:
    from wrivinder.results_table import run_results_table

    out = snakemake.output
    table = run_results_table(list(snakemake.input), snakemake.params.entries, out.csv, out.md, out.tex)
    log.info("results table: %d scene(s): %s", len(table), ", ".join(table["scene"]))
