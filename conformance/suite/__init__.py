"""The conformance suite: one module per lighting feature. Run with ``litmus run`` or
``pytest --pyargs conformance.suite --backend NAME``."""
