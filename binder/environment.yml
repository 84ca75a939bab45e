# Binder / JupyterHub (repo2docker) image. repo2docker reads this folder instead of the root
# files: an explicit python=X.Y (a minimum such as python>=3.11 is not taken as the version to
# install) and no local "-e ." (the conda build pack can build the environment before the
# repository is copied in, jupyterhub/repo2docker#1265): postBuild installs the package.
# Keep in step with pyproject.toml and ../environment.yml: tests/test_environment_sync.py.
name: rlnotes
channels:
  - conda-forge
dependencies:
  - python=3.12
  - pip
  - numpy>=2.0
  - matplotlib>=3.8
  - ipywidgets>=8.1
  - jupyterlab>=4.2
  - gymnasium>=1.0
  # test
  - pytest>=8.0
  - pytest-xdist>=3.6
  - nbval>=0.11
  - hypothesis>=6.100
  - pyyaml>=6.0
  - packaging>=24.0
  - nbclient>=0.10
  - nbformat>=5.10
  - ipykernel>=6.29
  - ruff>=0.6
  # handout (make student, make site)
  - nbconvert>=7.16
  - pip:
      # published on PyPI; installed by pip so the names need no conda-forge twin
      - jupyterlab-slideshow>=0.3.4
      - playwright>=1.50
      - django-static-mathjax>=3.2.2
