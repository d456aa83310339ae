"""tsb service: REST API, store, dispatch and clients around the solver."""
