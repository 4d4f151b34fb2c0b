"""The built-in plugins, one module per family of items, each registered by
:func:`gsi_assess.plugins.build_registry` exactly as a third-party plugin would be
(:data:`gsi_assess.plugins.BUILTIN_PLUGINS` lists them in registration order)."""
