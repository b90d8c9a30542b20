title: "Sliding Mode Control for a Frictional System: an executable reproduction"
author: "The frictionlib developers"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [".venv/*", "_build/*", "_vendor/*", "_assets/*", "data/*", "tests/*", "bench/*", "README.md", "**.ipynb_checkpoints"]

execute:
  # Chapters are executed by `make book` (nbconvert, fresh kernel, in place) and
  # stored with their outputs; the HTML build only renders what is stored.
  execute_notebooks: "off"

bibtex_bibfiles:
  - references.bib

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist

sphinx:
  # the API reference (api.md): autodoc reads the library's docstrings, napoleon their numpydoc sections
  extra_extensions:
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
    # every figure's image gets its caption as alt text (myst-nb leaves the file's hash)
    - frictionlib.book.alt_text
  config:
    # --- the API reference (api.md) ---
    # members in the order of each module's __all__; signatures without type hints (the docstrings
    # say the types and units); only documented members
    autodoc_member_order: bysource
    autodoc_typehints: none
    autodoc_inherit_docstrings: false
    # numpydoc sections (Parameters, Returns, Raises); parameter types as plain text, never as links
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_param: false
    napoleon_use_rtype: false
    napoleon_use_ivar: true
    napoleon_attr_annotations: false
    # no Python module index page (py-modindex.html): the API page's sections are the index
    html_domain_indices: false
    bibtex_reference_style: author_year
    numfig: true
    math_numfig: true
    numfig_secnum_depth: 1
    # the book's own numbers read "Figure 3.2", "Table 3.1"; the paper's are "the paper's Figure 7"
    numfig_format: {figure: "Figure %s", table: "Table %s", code-block: "Listing %s", section: "Section %s"}
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
    # text/markdown outputs are parsed as MyST, so frictionlib.book.display.table can emit a
    # numbered, captioned {list-table} directive that {numref} resolves
    nb_render_markdown_format: myst
    # MathJax from the build itself, never a CDN: `make mathjax` unpacks the pinned npm release
    # into the untracked _vendor/mathjax, and Sphinx copies _vendor/ into _build/html/_static/.
    # _assets/ holds the book's own CSS. Do not add a top-level _static/ folder: Jupyter Book
    # then loads every .js file found under every static path on every page (all of MathJax).
    html_static_path: ["_vendor", "_assets"]
    html_css_files: ["frictionlib.css"]
    mathjax_path: "mathjax/tex-chtml.js"

html:
  use_issues_button: false
  use_repository_button: false
