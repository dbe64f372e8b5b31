"""Command line: options → one pipeline call → output file → exit code."""
