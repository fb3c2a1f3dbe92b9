"""conformance.backends.desktop"""
