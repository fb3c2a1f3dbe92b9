"""conformance.backends.isolation"""
