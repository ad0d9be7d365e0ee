#!/usr/bin/python3
"""Checks the plugin's server-manager XML (Plugin/TWC.xml) for what ParaView
does not report clearly: a property nested inside another one (ParaView then
drops it with an obscure message), a property or proxy without documentation,
a filter outside the "Temporal Wavelet" menu or without a warning for reading
every time step, a missing reader or writer factory; with the codec's header,
that the writer's Segment Length default is the codec's (twc::DefaultSegmentFrames,
64 where it is 0, as vtkTWCWriter's constructor has it).

    /usr/bin/python3 test_plugin_xml.py Plugin/TWC.xml [IO/Format/twcCodec.h]
"""
import re
import sys
import xml.dom.minidom

PROPERTY_TAGS = ("IntVectorProperty", "DoubleVectorProperty", "StringVectorProperty",
                 "InputProperty", "ProxyProperty")


def children(node, tag=None):
    return [c for c in node.childNodes
            if c.nodeType == c.ELEMENT_NODE and (tag is None or c.tagName == tag)]


def main():
    document = xml.dom.minidom.parse(sys.argv[1])
    failures = []
    proxies = [p for group in document.getElementsByTagName("ProxyGroup")
               for p in children(group) if p.tagName.endswith("Proxy")]
    for proxy in proxies:
        name = proxy.getAttribute("name")
        if not children(proxy, "Documentation"):
            failures.append("%s has no Documentation" % name)
        for tag in PROPERTY_TAGS:
            for prop in proxy.getElementsByTagName(tag):
                where = "%s.%s" % (name, prop.getAttribute("name"))
                if prop.parentNode is not proxy:
                    failures.append("%s is nested in %s" % (where, prop.parentNode.tagName))
                if not children(prop, "Documentation"):
                    failures.append("%s has no Documentation" % where)
        hints = children(proxy, "Hints")
        group = proxy.parentNode.getAttribute("name")
        if group == "filters":
            menu = [m.getAttribute("category") for h in hints for m in children(h, "ShowInMenu")]
            if menu != ["Temporal Wavelet"]:
                failures.append("%s is not in the Temporal Wavelet menu" % name)
            if not any(children(h, "WarnOnCreate") for h in hints):
                failures.append("%s reads every time step but does not warn" % name)
    factories = {t: [f.getAttribute("extensions") for f in document.getElementsByTagName(t)]
                 for t in ("ReaderFactory", "WriterFactory")}
    for tag, extensions in factories.items():
        if extensions != ["twc"]:
            failures.append("%s for .twc missing (%s)" % (tag, extensions))
    if len(sys.argv) > 2:
        with open(sys.argv[2]) as header:
            found = re.search(r"constexpr\s+std::size_t\s+DefaultSegmentFrames\s*=\s*(\d+)",
                              header.read())
        if not found:
            failures.append("no DefaultSegmentFrames in %s" % sys.argv[2])
        else:
            expected = int(found.group(1)) or 64
            defaults = [p.getAttribute("default_values") for p in
                        document.getElementsByTagName("IntVectorProperty")
                        if p.getAttribute("name") == "SegmentLength" and
                        p.parentNode.getAttribute("name") == "TWCWriter"]
            if defaults != [str(expected)]:
                failures.append("TWCWriter.SegmentLength defaults to %s, the codec to %d" %
                                (defaults, expected))
    for f in failures:
        print("FAILED  " + f)
    print("%d proxies checked, %d problem(s)" % (len(proxies), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
