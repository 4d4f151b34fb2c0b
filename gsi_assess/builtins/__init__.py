"""The built-in plugins. Each module is registered by :func:`gsi_assess.plugins.build_registry`
exactly as a third-party plugin would be."""
