/* displaylist: a lit box compiled into a display list with glNewList(GL_COMPILE), holding its glMaterialfv
 * and its geometry, called twice per frame under different modelview matrices. The boxes turn by 20 degrees
 * in frame 0 and 50 in frame 1. */
#include "two_frames.h"
static float turn = 20.0f;
static GLuint box_list = 0;

/* One face of the unit box: its outward normal and four corners, counter-clockwise seen from outside. */
static void face(float nx, float ny, float nz, const float (*v)[3])
{
    glNormal3f(nx, ny, nz);
    for (int k = 0; k < 4; ++k)
        glVertex3f(v[k][0], v[k][1], v[k][2]);
}

static void compile_box(void)
{
    static const float px[4][3] = {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}};
    static const float nx[4][3] = {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}};
    static const float py[4][3] = {{-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}};
    static const float ny[4][3] = {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}};
    static const float pz[4][3] = {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}};
    static const float nz[4][3] = {{1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}};
    const GLfloat diffuse[] = {0.3f, 0.7f, 0.4f, 1.0f}, specular[] = {0.4f, 0.4f, 0.4f, 1.0f};
    box_list = glGenLists(1);
    glNewList(box_list, GL_COMPILE);
    glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse);
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular);
    glMaterialf(GL_FRONT, GL_SHININESS, 10.0f);
    glBegin(GL_QUADS);
    face(1, 0, 0, px);
    face(-1, 0, 0, nx);
    face(0, 1, 0, py);
    face(0, -1, 0, ny);
    face(0, 0, 1, pz);
    face(0, 0, -1, nz);
    glEnd();
    glEndList();
}

static void display(void)
{
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glPushMatrix();
    glTranslatef(-1.1f, 0.5f, 0.0f);
    glRotatef(turn, 1.0f, 1.0f, 0.0f);
    glScalef(0.6f, 0.6f, 0.6f);
    glCallList(box_list);
    glPopMatrix();
    glPushMatrix();
    glTranslatef(1.1f, -0.5f, 0.0f);
    glRotatef(-turn, 0.0f, 1.0f, 1.0f);
    glScalef(0.6f, 0.6f, 0.6f);
    glCallList(box_list);
    glPopMatrix();
    end_frame();
    turn += 30.0f;
}

static void reshape(int w, int h)
{
    ortho(w, h, 2.0, 10.0);
}

int main(int argc, char **argv)
{
    const GLfloat light_position[] = {1.0f, 2.0f, 3.0f, 0.0f};
    open_window(&argc, argv, "displaylist", GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_NORMALIZE); /* glScalef shortens the normals */
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    compile_box();
    run(display, reshape);
    return 0;
}
