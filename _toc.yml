# Table of contents (Jupyter Book 1.x)
format: jb-book
root: book/intro
parts:
  - caption: The workbook
    numbered: true
    chapters:
      - file: book/notation
      - file: book/how-to-run
  - caption: Back matter
    chapters:
      - file: book/bibliography
