"""Models from records: fits, merges, checks, the vehicle spec.  Never parses argv or prints."""
