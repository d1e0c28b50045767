"""Strokes: closed loops in shape space given by periodic samples (their trigonometric
interpolant), with timing, reversal, resampling and files.
"""

from geoflap.stroke.stroke import SPEED_KINDS, FourierCoefficients, Stroke

__all__ = ['FourierCoefficients', 'SPEED_KINDS', 'Stroke']
