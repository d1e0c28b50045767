"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: derivations/*.py, sha256 6c9f2ce62cb4aae70f3700b229c7e1a392a0a7e70e9df98b7035885a96f82ba8
"""

SOURCE_SHA256 = '6c9f2ce62cb4aae70f3700b229c7e1a392a0a7e70e9df98b7035885a96f82ba8'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
