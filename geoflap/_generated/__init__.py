"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: derivations/*.py, sha256 987345511977f640e757483e0dadc9abb65c946c3d6f754dc2bad3fc146d38b0
"""

SOURCE_SHA256 = '987345511977f640e757483e0dadc9abb65c946c3d6f754dc2bad3fc146d38b0'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
