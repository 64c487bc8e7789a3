/* The static program's code and read-only data, each a whole number of 2 MB
 * pages (Makefile APP_HUGETEXT; with -z max-page-size=0x200000 each starts on
 * a 2 MB boundary, in memory and in the file).  The pads end each segment on
 * the next boundary; their inputs give them their segment's flags
 * (app/static/hugetext.c).  A start then maps each 2 MB of the file's page
 * cache, where it is one 2 MB page (app/tools/pagecache.c), with one entry
 * (docs/performance.md "Code on 2 MB pages"). */
SECTIONS
{
  .hugepad.text : { KEEP(*(.hugepad.text)) . = ALIGN(0x200000); }
}
INSERT AFTER .fini;
SECTIONS
{
  .hugepad.rodata : { KEEP(*(.hugepad.rodata)) . = ALIGN(0x200000); }
}
INSERT AFTER .gcc_except_table;
