# Jupyter Book 1.x configuration. Build with `make book` (HTML in book/_build/html/).
title: "Learning motion primitives with the Mimesis Model: a replication"
author: "The mimesis-replication contributors"
copyright: "2026"
only_build_toc_files: true

execute:
  # A notebook runs when its cells changed (jupyter-cache) or when anything else its outputs
  # depend on changed: `make book` first empties this cache if the library, data/ or
  # requirements.txt changed (python -m replication.pipeline.notebook_cache). Heavy
  # results come from the results cache (.cache/) either way. Paths are relative to the
  # repository root, where make runs.
  execute_notebooks: cache
  cache: book/_build/.jupyter_cache
  timeout: 1800              # seconds a cell may take
  allow_errors: false

parse:
  myst_enable_extensions: [amsmath, dollarmath]

bibtex_bibfiles: [references.bib]

html:
  use_repository_button: false
  use_issues_button: false
  use_download_button: false

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline  # MathJax bundled into _static: no CDN, math offline
    - replication.book.interactive # plotly's JavaScript written once into _static: no CDN
  config:
    nb_execution_raise_on_error: true   # a failing cell fails the build
    nb_render_markdown_format: myst     # display(Markdown(...)) tables render as tables
    html_show_copyright: false
    html_copy_source: false             # no second copy of every notebook (the download
                                        # button is off): the HTML stays well under 60 MB
