"""tsb workers: thin task functions (ids in, store writes out) and the dispatchers that run them."""
