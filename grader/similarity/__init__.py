"""``jgrade similarity``: which students' code looks alike, and whose looks like the reference's.

* ``code``: a student's own code in a notebook (each graded function's, and what else they wrote),
  the released notebook's code (boilerplate), and the reference's code, as documents;
* ``reference``: the reference's documents, read from ``reference/``'s files without running them;
* ``tokens``: Python code read as Pygments' lexer reads it, in one pass of ``re``;
* ``compare``: fingerprints of documents and their overlap (copydetect's winnowing over tokens);
* ``store``: the figures kept in the gradebook, so a rerun on unchanged code reuses them;
* ``page``: the HTML page and the CSV files;
* ``command``: the command, from submissions to the page.
"""
