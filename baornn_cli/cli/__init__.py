"""The ``baornn`` command line: the only package that prints or exits."""
