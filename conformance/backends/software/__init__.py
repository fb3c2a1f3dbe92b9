"""conformance.backends.software"""
