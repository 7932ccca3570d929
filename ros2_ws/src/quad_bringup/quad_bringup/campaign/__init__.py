"""Flight campaigns: one spec, many harness flights on a Dask cluster, one Parquet table.

``quad campaign SPEC.yaml`` expands a campaign spec (:mod:`.spec`) into flights, each a
complete scenario mapping keyed by a content hash (:mod:`.identity`), validates every one,
flies them as Dask tasks through the ROS-free harness (:mod:`.flight`, :mod:`.engine`),
journals each result as it arrives (:mod:`.journal`, so a killed campaign resumes), and
writes the table (:mod:`.table`). ``quad campaign report DIR`` (:mod:`.report`) and
``quad campaign reflight DIR ROW`` (:mod:`.reflight`) read it; :mod:`.cli` parses the
command line.

A campaign directory holds::

    spec.yaml        the spec as given (its base scenario is resolved into every flight)
    journal.jsonl    one line per finished flight, appended as results stream back
    campaign.parquet the table: one row per flight, in expansion order
    summary.json     counts, wall time and throughput of the last invocation
    reflights/       scenario files and run directories of ``quad campaign reflight``
"""
