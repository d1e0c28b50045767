"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: derivations/*.py, sha256 bf72dce9434982696d6be926437244b54a1cc277f1de2660e2ead0aa1609796a
"""

SOURCE_SHA256 = 'bf72dce9434982696d6be926437244b54a1cc277f1de2660e2ead0aa1609796a'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
