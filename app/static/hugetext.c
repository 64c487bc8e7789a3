/* The pads' inputs of app/static/hugetext.ld: one byte each, in a section of
 * the code's flags and one of the read-only data's, so that each pad belongs
 * to its segment (an output section of the script's bytes alone would be
 * writable). */
__asm__(".section .hugepad.text,\"ax\",@progbits\n"
        "\t.byte 0xcc\n"
        ".section .hugepad.rodata,\"a\",@progbits\n"
        "\t.byte 0\n"
        ".text\n");
