"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: geoflap/model/derive/*.py, sha256 cd476471addc7933102bd8633faada1260ca3771fdc83d309f26a9c4ee2389bd
"""

SOURCE_SHA256 = 'cd476471addc7933102bd8633faada1260ca3771fdc83d309f26a9c4ee2389bd'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
