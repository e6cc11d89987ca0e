# The software of every rule (`snakemake --software-deployment-method conda`): the dependencies of
# pyproject.toml and the project itself. Without that flag the rules run in the current Python
# environment (`pip install -e '.[workflow]'`, the README's quick start) and this file is unused.
# Snakemake copies the file to .snakemake/conda/<hash>.yaml before creating the environment, so
# the relative path ../.. below is the workflow's working directory (the repository root).
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python =3.11
  - numba >=0.59
  - numpy >=1.24
  - xarray >=2023.6
  - netcdf4 >=1.6
  - pyyaml >=6.0
  - matplotlib-base >=3.7
  - pip
  - pip:
      - -e ../..
