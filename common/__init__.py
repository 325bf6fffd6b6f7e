"""Facts every package shares, declared once: units and their conversions, physical constants, the wheel order,
the layout of flat vectors, and the definitions the reports use (a spin). Imports nothing but the standard library.
"""
