"""Built-in robots: one module each, with a ``ROBOTS`` dict name -> factory."""
