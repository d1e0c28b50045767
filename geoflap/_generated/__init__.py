"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: derivations/*.py, sha256 e592f11a024d5076a888f5e69a9d3c7f0299339866d4bb86b4077983495b9f13
"""

SOURCE_SHA256 = 'e592f11a024d5076a888f5e69a9d3c7f0299339866d4bb86b4077983495b9f13'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
