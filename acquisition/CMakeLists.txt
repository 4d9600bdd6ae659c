# acquisition: filled in by its issue
