# Local runs: `snakemake --profile profiles/local <target>` (what `make demo` uses).
cores: 2
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
default-resources:
  mem_mb: 4000
  runtime: 60
