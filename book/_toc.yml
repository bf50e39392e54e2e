# One notebook per chapter; book/notebooks is a link to the repository's notebooks/.
format: jb-book
root: notebooks/00_front
chapters:
  - file: notebooks/01_introduction
  - file: notebooks/02_demonstration
  - file: notebooks/03_abstraction
  - file: notebooks/04_interpolation
  - file: notebooks/05_generation
  - file: notebooks/06_box_sizes
  - file: notebooks/07_box_heights
  - file: notebooks/08_results
  - file: notebooks/09_inamura_recognition
  - file: notebooks/10_inamura_nodes
  - file: notebooks/11_generation_ga
  - file: notebooks/12_mimesis_loop
  - file: notebooks/13_beyond_the_paper
  - file: notebooks/14_conclusion
