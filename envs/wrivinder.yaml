# For `snakemake --software-deployment-method conda` (not needed otherwise; conda is not on our CI).
# Same pins as requirements.txt; run with PYTHONPATH=$PWD so the scripts find the wrivinder library.
name: wrivinder
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - torch==2.13.0
      - numpy==2.4.6
      - scipy==1.17.1
      - pandas==3.1.2
      - pyyaml==6.0.4
      - pillow==13.0.0
      - tqdm==4.70.1
      - opencv-python-headless==5.1.0.95
      - pycolmap==4.2.1
      - numba==0.68.1
      - open3d-cpu==0.20.0
      - rasterio==1.4.4
      - pyproj==3.7.2
      - transformers==5.23.0
      - huggingface-hub==2.7.0
      - safetensors==0.8.0
      - tokenizers==0.23.3
      - regex==2026.12.10
      - typer==0.29.3
      - snakemake==9.27.1
      - snakemake-executor-plugin-cluster-generic==1.0.9
      - snakemake-executor-plugin-slurm==2.8.0
      - pytest==9.2.0
      - setuptools==84.2.1
