"""What only the reader's book shows, over both papers: the front page's scorecard and chapter
14's summary (:mod:`~replication.book.front`), trial videos (:mod:`~replication.book.videos`,
:mod:`~replication.book.media`) and figures to turn (:mod:`~replication.book.interactive`)."""
