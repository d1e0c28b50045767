"""SymPy derivations of the models: the planar chain of ellipses (:mod:`.chain`), the shipped
model specs (:mod:`.specs`), the NumPy code printer (:mod:`.emit`) and the driver that
writes, checks or typesets the generated code (:mod:`.generate`, ``geoflap derive``).
"""
