"""Reports, rendered from the results files alone.

The summary, plots, the document (Markdown and HTML), the index, atomic writes.
No module here imports a solver: a report is rendered from its folder's files.
"""
