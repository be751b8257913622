"""Golden frames: manifests of cases, references, comparison, reports, the pytest plugin."""
