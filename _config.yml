# Jupyter Book 1.x configuration (https://jupyterbook.org/en/stable/customize/config.html)
title: "GSP navigation errors: influence functions, GNSS correction and Kalman estimation"
author: "The gspnav workbook authors"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, .venv, .pytest_cache, "**/.pytest_cache", .git, .ci, "**.ipynb_checkpoints", README.md, CONTRIBUTING.md, node_modules, data, tests, benchmarks, tools, src]

execute:
  # The book shows the outputs stored in the notebooks; they are checked by nbval (make test).
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: false
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: none
  binderhub_url: ""
  thebe: false

latex:
  latex_documents:
    targetname: gspnav.tex

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline
    - sphinx.ext.autodoc
    - sphinx_exercise
  # numpydoc sections of the package's docstrings through sphinx.ext.napoleon (book/_ext)
  local_extensions:
    gspnav_numpydoc: book/_ext
    # the kernel-free explorer: exported arrays, its JavaScript and uPlot (vendored in
    # book/_static/vendor/uplot: the build needs no Node.js) into _static/gspnav
    gspnav_linear: book/_ext
    # every figure's alternative text from the figure registry (gspnav.display.figures)
    gspnav_alt: book/_ext
    # a {numref} reads the doctree of the page it points to once a build, not once a reference
    gspnav_numref: book/_ext
    # a page's doctree is pickled without the build environment (nested parses of autodoc)
    gspnav_doctree: book/_ext
    # the single-page HTML build that `make pdf` prints gets the HTML visitors of every node
    gspnav_singlehtml: tools/pdf
  config:
    # A Python cross-reference ({py:func}, :func: in a docstring, a type in a signature) that
    # does not resolve is a warning, so the strict build (-W) fails on it.  No intersphinx: the
    # build stays offline, so names of other packages cannot resolve; only they are ignored.
    nitpicky: true
    nitpick_ignore_regex:
      # the two types of other packages the docstrings name (cannot resolve without intersphinx)
      - ["py:class", "matplotlib\\.figure\\.Figure"]
      - ["py:class", "types\\.MappingProxyType"]
      # the standard library's modules and classes named in docstrings (no intersphinx either)
      - ["py:mod", "importlib\\.resources|tomllib"]
      - ["py:class", "argparse\\.ArgumentParser|string"]
    # The API page (book/api.md): members in the order of the source, types from the docstrings
    autodoc_member_order: bysource
    autodoc_typehints: none
    # a default shown as the source writes it (GENERATED, not the build machine's path)
    autodoc_preserve_defaults: true
    # The API pages' functions and classes are not entries of the table of contents: their
    # modules are (the "On this page" list stays a list of modules).  With them, every page's
    # sidebar copied a tree of ~4000 entries: the strict build took 75 s here against 48 s.
    toc_object_entries: false
    # Citations numbered, in the text as in the bibliography ("[3]"); the bibliography lists
    # the cited works only, sorted by author (pybtex's plain style)
    bibtex_reference_style: label
    bibtex_default_style: plain
    numfig: true
    math_numfig: true
    math_eqref_format: "({number})"
    nb_merge_streams: true
    # Markdown outputs (the tables of display(Markdown(...))) parsed as MyST: tables, math, roles
    nb_render_markdown_format: myst
    suppress_warnings: ["mystnb.unknown_mime_type"]
    html_show_copyright: true
    html_last_updated_fmt: ""
    mathjax3_config:
      tex:
        tags: ams
