"""One module per command: options + spec + records → new spec + report.  The only layer that reads or writes spec blocks."""
