"""Parameter studies: many independent runs of one case, gathered into one table and a plot.

    cases.py     case registry: name -> "module:function", resolved lazily
    grammar.py   --param / --fixed grammar and the Cartesian product of the swept values
    executor.py  one submit / as_completed interface: local processes or a Dask cluster
    run.py       run every case through an executor; failures recorded, never raised
    output.py    DIR/sweep.csv, DIR/sweep.json, DIR/sweep.png (written atomically)
    progress.py  progress on stderr (tqdm when installed, else a plain counter)
    demo.py      the "beam" demo case (cantilever tip deflection), for tests and benchmarks

The user documentation is docs/sweep.md.
"""
