"""The Python shared by the scripts in tools/, one concept a module:

    repo      where the repository is; command-line paths and paths as pages print them
    runs      reading run folders (metrics.json, series.csv, load_deflection.csv, fields.h5)
              and finding the orthopd binary
    paper     the paper's numbers (Zhou et al. 2022) and what it says a crack does
    markdown  the formatting of the generated pages (tables, times) and writing them whole
    plotting  matplotlib without a display, the plots of runs and the files they are saved to
    images    montages of the solver's damage images
    bench     Google Benchmark's JSON: medians, names, running one filter
    stats     the A/B statistics: ratios, their median and quartiles
    stability the stability matrix's summary (docs/stability.md, the section of docs/accuracy.md)
    plates    where a point of a dynamic scene's plate lies (grip, free edge, flaw, interior)
    timestep  the time-step and precision grid of tools/study.py: scenes, dt, runs, rows
    timestep_choice  its criteria, the cheapest setting of a scene and the one for every scene
    timestep_convergence  which of its metrics converge in dt, and the sentences saying why
    timestep_report  its section of docs/accuracy.md, plots, timestep.csv, timestep-choice.json

A script in tools/ imports it as `from orthopd_tools import ...`: the package sits beside the
scripts, and a script's own folder is the first entry of Python's module path.
"""
