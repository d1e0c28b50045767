"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: geoflap/model/derive/*.py, sha256 ef3cdc38c3e7c1b2c35b676857933d30f0a10d49acf8820977c16260b4b0f7fa
"""

SOURCE_SHA256 = 'ef3cdc38c3e7c1b2c35b676857933d30f0a10d49acf8820977c16260b4b0f7fa'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
