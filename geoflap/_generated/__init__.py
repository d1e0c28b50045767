"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: derivations/*.py, sha256 14ad4d2682af819316d10ed25be252831954772e9ff5ed0896f3d9ba7288573f
"""

SOURCE_SHA256 = '14ad4d2682af819316d10ed25be252831954772e9ff5ed0896f3d9ba7288573f'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
