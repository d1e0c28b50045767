"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: derivations/*.py, sha256 861321bd2489ece11e61601db6a7db024af99dfd34c1028cc5a71ea30a665007
"""

SOURCE_SHA256 = '861321bd2489ece11e61601db6a7db024af99dfd34c1028cc5a71ea30a665007'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
