/* fails: opens its window, says why it gives up, and exits with status 3 before any frame. */
#include <GL/freeglut.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    glutInit(&argc, argv);
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB);
    glutCreateWindow("fails");
    fprintf(stderr, "fails: no configuration file\n");
    exit(3);
}
